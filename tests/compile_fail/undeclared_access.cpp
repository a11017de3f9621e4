// Must not compile: a system reaching a component its view does not declare (ctest undeclared_*; one case per
// DENSUS_CASE). The build refuses these before any test runs; this file shows that it does.
#include "ecs/schedule.hpp"

namespace densus {
namespace P = key::particles;

#if DENSUS_CASE == 1  // a read of an undeclared component
using V = View<Reads<P::pos>, Writes<P::force>>;
void body(V v, Step&) { (void)v.get<P::vel>(); }
#elif DENSUS_CASE == 2  // a write to a component declared as a read
using V = View<Reads<P::pos>, Writes<P::force>>;
void body(V v, Step&) { v.get<P::pos>()[0].x = 1; }
#elif DENSUS_CASE == 3  // a helper that reaches more than its caller declares
using V = View<Reads<P::pos>, Writes<P::force>>;
using Helper = View<Reads<P::pos, P::vel>, Writes<>>;
void helper(Helper) {}
void body(V v, Step&) { helper(v); }
#else                   // the control: the same system within its declaration compiles
using V = View<Reads<P::pos>, Writes<P::force>>;
void body(V v, Step&) { v.get<P::force>()[0] = v.get<P::pos>()[0]; }
#endif

const System probe = make_system<V>("probe", always, body);
}  // namespace densus
