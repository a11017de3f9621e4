// The contact law's parameters (kernels/contact.hpp; docs/model.md section 2): what the settings hold and the
// contact kernel reads, without the kernel's declarations.
#pragma once

namespace densus {

struct ContactParams {
  double kn_over_r = 5e5;
  double ks_ratio = 0.5;
  double tan_phi = 0.5773502691896257;
  double roughness = 0.035;
  double dt = 1e-4;
  bool operator==(const ContactParams&) const = default;
};

}  // namespace densus
