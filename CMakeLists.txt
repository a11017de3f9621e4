cmake_minimum_required(VERSION 3.20)
# The project's Release flags, as the cache's default: set before project() so that the compiler's own default
# (-O3) does not replace them, and a -DCMAKE_CXX_FLAGS_RELEASE=... given by the user is kept.
# No -ffast-math: results must be reproducible and NaN checks must work.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "C++ flags of Release builds (densus default: -O2 -DNDEBUG)")
# C is enabled because FindHDF5 needs it.
project(densus C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# sqrt need not set errno: without this GCC follows every sqrtsd with a test and a libm call path.
# Results are unchanged (errno is never read).
add_compile_options(-fno-math-errno)
# Opt-in build for this machine's vector units (AVX2/AVX-512). -ffp-contract=off keeps every product
# and sum rounded on its own (no fused multiply-add), so a native build gives the same bits on any
# thread count and the same physics as the portable one.
option(DENSUS_NATIVE "build for the host CPU (-march=native), bit-reproducible (-ffp-contract=off)" OFF)
if(DENSUS_NATIVE)
  add_compile_options(-march=native -ffp-contract=off)
endif()

# The contact law's branch-free block loop (kernels/contact.cpp) vectorises only if GCC may compute the
# arms of its selects unconditionally, i.e. assume no floating-point trap (none is ever enabled). Values and
# rounding are unchanged: the flag only permits speculating operations whose result is then discarded.
# -ffp-contract=off: its AVX2 and AVX-512 clones of the law must not fuse multiply-adds (the same bits on any CPU).
set_source_files_properties(kernels/contact.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
# The same for the lubrication solve's lane-blocked pair law (kernels/lubrication_product.cpp).
set_source_files_properties(kernels/lubrication_product.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")

option(DENSUS_TESTS "build the tests" ON)
option(DENSUS_BENCH "build the benchmarks" ON)
option(DENSUS_FUZZ "build the libFuzzer target for the scene parser (needs clang; tools/fuzz)" OFF)

find_package(TBB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CGAL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# The Python the tests and tools run with: the first python3 on PATH that imports numpy and h5py (a python3
# earlier on PATH, a pyenv shim for example, may lack them). -DDENSUS_PYTHON=... chooses another.
if(NOT DENSUS_PYTHON)
  string(REPLACE ":" ";" densus_path "$ENV{PATH}")
  foreach(dir IN LISTS densus_path)
    if(EXISTS "${dir}/python3")
      execute_process(COMMAND "${dir}/python3" -c "import numpy, h5py" RESULT_VARIABLE py_rc OUTPUT_QUIET ERROR_QUIET)
      if(py_rc EQUAL 0)
        set(DENSUS_PYTHON "${dir}/python3" CACHE FILEPATH "python3 with numpy and h5py, for the tests and tools")
        break()
      endif()
    endif()
  endforeach()
  if(NOT DENSUS_PYTHON)
    message(WARNING "no python3 with numpy and h5py on PATH: the Python tests are not built (tools/setup installs "
                    "python3-numpy and python3-h5py)")
  endif()
endif()

# The version `densus --version` prints: git describe at configure time, or the project's when not a checkout.
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE DENSUS_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_rc)
if(NOT git_rc EQUAL 0 OR DENSUS_GIT_VERSION STREQUAL "")
  set(DENSUS_GIT_VERSION "0.1-unknown")
endif()

# The layers, each folder its own library, linked only downward (docs/architecture.md "Layout"):
#   components (ecs/components/) <- kernels (kernels/) <- flow (flow/) <- io (ecs/io/, the typed scene and the
#   world's state helpers) <- core (ecs/: the schedule, the systems, the run loop) <- the command line (tools/).
# An include that goes up a layer is refused by the `layers` test (tools/check-layers), since a header does
# not need a link to be included.
add_library(densus_components STATIC ecs/components/tables.cpp)
target_include_directories(densus_components PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_library(densus_kernels STATIC
  kernels/cell_list.cpp
  kernels/contact.cpp
  kernels/walls.cpp
  kernels/integrate.cpp
  kernels/plates.cpp
  kernels/stress.cpp
  kernels/packing.cpp
  kernels/lubrication.cpp
  kernels/reorder.cpp
  kernels/lubrication_implicit.cpp
  kernels/lubrication_product.cpp
  kernels/guards.cpp
  kernels/energy.cpp
)
target_link_libraries(densus_kernels PUBLIC densus_components TBB::tbb)

# CGAL is slow to compile: it lives in this one translation unit behind flow/triangulation.hpp.
add_library(densus_triangulation STATIC flow/triangulation.cpp)
target_link_libraries(densus_triangulation PUBLIC densus_components PRIVATE CGAL::CGAL)

# DEM-PFV pore fluid (flow/): Eigen and CHOLMOD are linked here only (the run loop calls it through PoreFlow;
# a scene without fluid.coupling builds no network).
find_package(Eigen3 REQUIRED NO_MODULE)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(densus_flow STATIC
  flow/pore_geometry.cpp
  flow/pore_network.cpp
  flow/fluid_forces.cpp
  flow/pressure_solver.cpp
  flow/factor_solve.cpp
  flow/network_checks.cpp
  flow/order_carry.cpp
  flow/pore_flow.cpp
)
target_include_directories(densus_flow PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(densus_flow PUBLIC densus_kernels densus_triangulation PRIVATE Eigen3::Eigen ${CHOLMOD_LIBRARY})

# Input and output: scene files and their typed settings, HDF5 run files (frames, /pairs, /restart), summary.json,
# run.xdmf; and the world's state helpers they share with the run loop (the id and space orders, the steady state).
add_library(densus_io STATIC
  ecs/io/scene.cpp
  ecs/io/scene_schema.cpp
  ecs/io/scene_text.cpp
  ecs/io/h5.cpp
  ecs/io/particle_files.cpp
  ecs/io/snapshot.cpp
  ecs/io/restart.cpp
  ecs/io/restart_plan.cpp
  ecs/io/restart_state.cpp
  ecs/io/summary.cpp
  ecs/io/xdmf.cpp
  ecs/settings.cpp
  ecs/steady_state.cpp
  ecs/particle_order.cpp
  ecs/world.cpp
)
target_include_directories(densus_io PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(densus_io PUBLIC densus_flow ${HDF5_C_LIBRARIES} tomlplusplus::tomlplusplus
                      PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(densus_io PUBLIC ${HDF5_DEFINITIONS})

# The run loop: the world's systems (one file each in ecs/systems/, picked up here, plus a line in
# ecs/systems/registry.cpp), the schedule, set-up, rebuild policies, the simulation. No CGAL or CHOLMOD here:
# a dry scene pays only for what it uses.
file(GLOB DENSUS_SYSTEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ecs/systems/*.cpp)
add_library(densus_core STATIC
  ecs/time_step.cpp
  ecs/setup.cpp
  ecs/neighbour_rebuild.cpp
  ecs/pore_flow_build.cpp
  ecs/thread_trial.cpp
  ecs/observe.cpp
  ecs/progress.cpp
  ecs/run_signals.cpp
  ecs/schedule.cpp
  ecs/world_fingerprint.cpp
  ecs/simulation.cpp
  ecs/simulation_script.cpp
  ecs/simulation_restart.cpp
  ${DENSUS_SYSTEM_SOURCES}
)
target_link_libraries(densus_core PUBLIC densus_io PRIVATE nlohmann_json::nlohmann_json)

add_executable(densus tools/densus.cpp)
target_link_libraries(densus PRIVATE densus_core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(densus PRIVATE DENSUS_VERSION="${DENSUS_GIT_VERSION}")
# run.h5 -> run.xdmf for ParaView/VisIt (also for runs written before the run loop wrote it).
add_executable(densus-xdmf tools/xdmf.cpp)
target_link_libraries(densus-xdmf PRIVATE densus_core)

# The Python module `densus` (tools/python/densus_module.cpp; pybind11 from Debian's pybind11-dev, which tools/setup
# installs): built into build/python when pybind11 is found, for the python3 the tests use, and not in sanitizer
# builds (an instrumented module does not load into an uninstrumented interpreter). It links position-independent
# copies of the libraries (same sources, options and links), so that the CLI's own code is unchanged.
if(NOT DEFINED Python_EXECUTABLE AND DENSUS_PYTHON)
  set(Python_EXECUTABLE ${DENSUS_PYTHON})
endif()
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND Python_FOUND AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(densus_libraries densus_components densus_kernels densus_triangulation densus_flow densus_io densus_core)
  foreach(lib ${densus_libraries})
    get_target_property(src ${lib} SOURCES)
    add_library(${lib}_pic STATIC ${src})
    set_target_properties(${lib}_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
    foreach(prop INCLUDE_DIRECTORIES INTERFACE_INCLUDE_DIRECTORIES COMPILE_DEFINITIONS INTERFACE_COMPILE_DEFINITIONS
                 COMPILE_OPTIONS LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(value ${lib} ${prop})
      if(value)
        foreach(dep ${densus_libraries})  # the copies link each other (also inside $<LINK_ONLY:...>)
          list(TRANSFORM value REPLACE "^${dep}$" "${dep}_pic")
          list(TRANSFORM value REPLACE ":${dep}>" ":${dep}_pic>")
        endforeach()
        set_target_properties(${lib}_pic PROPERTIES ${prop} "${value}")
      endif()
    endforeach()
  endforeach()
  pybind11_add_module(densus_python MODULE tools/python/densus_module.cpp)
  set_target_properties(densus_python PROPERTIES OUTPUT_NAME densus LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python)
  target_link_libraries(densus_python PRIVATE densus_core_pic)
  set(DENSUS_PYTHON_MODULE ON)
else()
  message(STATUS "densus Python module not built (pybind11-dev not found, or a sanitizer build)")
endif()

if(DENSUS_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_executable(densus_tests
    tests/test_vec_box.cpp
    tests/test_contact.cpp
    tests/test_neighbours.cpp
    tests/test_scene.cpp
    tests/test_scene_keys.cpp
    tests/test_guard_run.cpp
    tests/test_guard_warn.cpp
    tests/test_energy_budget.cpp
    tests/test_io.cpp
    tests/test_determinism.cpp
    tests/test_lubrication.cpp
    tests/test_lubrication_implicit.cpp
    tests/test_triangulation.cpp
    tests/test_pair_power.cpp
    tests/test_schedule.cpp
    tests/test_pore_network.cpp
    tests/test_throat_geometry.cpp
    tests/test_flow_failures.cpp
    tests/test_pore_flow.cpp
    tests/test_pairs_export.cpp
    tests/test_reorder.cpp
    tests/test_scene_bad.cpp
    tests/test_guards.cpp
    tests/test_restart_cli.cpp
    tests/test_restart_state.cpp
    tests/test_run_cli.cpp
    tests/test_pfv_coupling.cpp
    tests/test_steady_state.cpp
    tests/test_fluid_viscous.cpp
    tests/test_rate_control.cpp
    tests/test_lees_edwards.cpp
    tests/test_particle_order.cpp
    tests/test_order_carry.cpp
    tests/test_step_alloc.cpp
    tests/test_large_run.cpp
    tests/test_factor_solve.cpp
    tests/test_declared_writes.cpp
  )
  target_link_libraries(densus_tests PRIVATE densus_core densus_flow GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(densus_tests PRIVATE DENSUS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                             DENSUS_BINARY="$<TARGET_FILE:densus>")
  add_dependencies(densus_tests densus)
  include(GoogleTest)
  # Every test has a time limit: a hung loop fails instead of stalling CI. ThreadSanitizer makes the whole-run
  # tests 20-50 times slower (bench/RESULTS.md).
  set(densus_test_timeout 300)
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=thread")
    set(densus_test_timeout 1500)
  endif()
  gtest_discover_tests(densus_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${densus_test_timeout})
  # ThreadSanitizer builds only (tools/test --sanitize=thread): a deliberately racy kernel that TSan must flag.
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=thread")
    add_executable(tsan_canary tests/tsan_canary.cpp)
    target_include_directories(tsan_canary PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(tsan_canary PRIVATE TBB::tbb)
    add_test(NAME tsan_catches_a_race COMMAND tsan_canary)
    set_tests_properties(tsan_catches_a_race PROPERTIES PASS_REGULAR_EXPRESSION "ThreadSanitizer: data race"
                         ENVIRONMENT "TSAN_OPTIONS=halt_on_error=0:exitcode=0")
  endif()
  # The include layers (tools/check-layers; docs/architecture.md "Layout"): the tree, and a planted upward include
  # that the check must refuse.
  add_test(NAME layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/check-layers ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME layers_self_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/check-layers --self-test)
  # Declared access is checked by the compiler (ecs/access.hpp): a system that reads what its view does not
  # declare, writes what it declares as a read, or hands its view to a helper that reaches more does not compile;
  # the same system within its declaration does (the control).
  set(access_probe ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${CMAKE_CURRENT_SOURCE_DIR}
      ${CMAKE_CURRENT_SOURCE_DIR}/tests/compile_fail/undeclared_access.cpp)
  add_test(NAME declared_access_compiles COMMAND ${access_probe} -DDENSUS_CASE=0)
  add_test(NAME undeclared_read_does_not_compile COMMAND ${access_probe} -DDENSUS_CASE=1)
  add_test(NAME write_to_a_read_does_not_compile COMMAND ${access_probe} -DDENSUS_CASE=2)
  add_test(NAME wider_helper_does_not_compile COMMAND ${access_probe} -DDENSUS_CASE=3)
  set_tests_properties(undeclared_read_does_not_compile PROPERTIES PASS_REGULAR_EXPRESSION
                       "this view does not declare the component")
  set_tests_properties(write_to_a_read_does_not_compile PROPERTIES PASS_REGULAR_EXPRESSION
                       "read-only|const-qualified")
  set_tests_properties(wider_helper_does_not_compile PROPERTIES PASS_REGULAR_EXPRESSION
                       "the helper's view reads a component the caller's view does not declare")
  if(DENSUS_PYTHON)
    # The analysis package tools/python/densus_analysis with Debian's python3 (numpy, h5py, matplotlib): synthetic
    # data with known answers, and two 200-sphere runs of this densus against which the row stress, block averages
    # and stopping rule must agree with the C++ (tests/test_against_densus.py).
    add_test(NAME analysis_python
             COMMAND ${DENSUS_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/tools/python/tests
                     -t ${CMAKE_CURRENT_SOURCE_DIR}/tools/python/tests)
    set_tests_properties(analysis_python PROPERTIES TIMEOUT 120
                         ENVIRONMENT "MPLBACKEND=Agg;DENSUS=$<TARGET_FILE:densus>")
    if(DENSUS_PYTHON_MODULE)
      # the module against the CLI on a 200-sphere dry scene (tools/python/tests/module/test_module.py)
      add_test(NAME python_module COMMAND ${DENSUS_PYTHON} -m unittest discover
                                          -s ${CMAKE_CURRENT_SOURCE_DIR}/tools/python/tests/module)
      set_tests_properties(python_module PROPERTIES TIMEOUT 300
                           ENVIRONMENT "DENSUS_PYTHON=${CMAKE_CURRENT_BINARY_DIR}/python;DENSUS=$<TARGET_FILE:densus>")
    endif()
    # tools/reproduce: the rerun rules and the named grids (their points, plans, restarts, failing and derived
    # points) with a stand-in binary, and the quick paper workflow's plan (-n).
    add_test(NAME reproduce_workflow
             COMMAND ${DENSUS_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/tests/reproduce
                     -t ${CMAKE_CURRENT_SOURCE_DIR}/tests/reproduce)
    add_test(NAME reproduce_plan
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/reproduce/run --quick --out ${CMAKE_CURRENT_BINARY_DIR}/reproduce-plan
                     -n --quiet)
    set_tests_properties(reproduce_workflow PROPERTIES TIMEOUT 300)
    set_tests_properties(reproduce_plan PROPERTIES TIMEOUT 120 ENVIRONMENT DENSUS=$<TARGET_FILE:densus>)
    # tools/sweep with the real binary: a two-point sweep (N = 150), its sweep.csv and its plot read back.
    add_test(NAME sweep_plot COMMAND ${DENSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep/test_sweep_plot.py)
    set_tests_properties(sweep_plot PROPERTIES TIMEOUT 300 ENVIRONMENT "DENSUS=$<TARGET_FILE:densus>;MPLBACKEND=Agg")
    # tools/sweep grid with the real binary at N = 60: stability (a refused case, the run.h5 checks), a continued
    # chain of the fast sweep (its derived rate), pfv_transient continued by restart, rate_control and
    # viscous_limit through their tables and figures.
    add_test(NAME sweep_grid COMMAND ${DENSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep/test_sweep_grid.py)
    set_tests_properties(sweep_grid PROPERTIES TIMEOUT 300 ENVIRONMENT "DENSUS=$<TARGET_FILE:densus>;MPLBACKEND=Agg")
    # run.xdmf read back by the reference XDMF 3 library (Debian libxdmf-dev, serial build).
    find_path(XDMF_INCLUDE Xdmf.hpp)
    # The serial build of the library (Debian installs it beside an MPI one, in <libdir>/xdmf/serial).
    find_library(XDMF_LIB Xdmf PATH_SUFFIXES xdmf/serial)
    find_library(XDMF_CORE_LIB XdmfCore PATH_SUFFIXES xdmf/serial)
    find_package(LibXml2 QUIET)
    if(XDMF_INCLUDE AND XDMF_LIB AND XDMF_CORE_LIB AND LibXml2_FOUND)
      add_executable(xdmf_dump tests/xdmf/xdmf_dump.cpp)
      target_include_directories(xdmf_dump PRIVATE ${XDMF_INCLUDE} ${HDF5_INCLUDE_DIRS} ${LIBXML2_INCLUDE_DIRS})
      target_link_libraries(xdmf_dump PRIVATE ${XDMF_LIB} ${XDMF_CORE_LIB})
      add_test(NAME xdmf_roundtrip
               COMMAND ${DENSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/xdmf/test_xdmf.py $<TARGET_FILE:densus>
                       $<TARGET_FILE:densus-xdmf> $<TARGET_FILE:xdmf_dump> ${CMAKE_CURRENT_SOURCE_DIR})
      set_tests_properties(xdmf_roundtrip PROPERTIES TIMEOUT 120)
    else()
      message(WARNING "libxdmf-dev not found: the xdmf_roundtrip test is not built (tools/setup installs it)")
    endif()
    # run.xdmf opened by ParaView's XDMF 2 and XDMF 3 readers (pvpython; Debian paraview, python3-paraview). The test
    # fails when pvpython is missing: tools/setup installs it.
    add_test(NAME xdmf_paraview
             COMMAND ${DENSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/xdmf/test_paraview.py $<TARGET_FILE:densus>
                     ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(xdmf_paraview PROPERTIES TIMEOUT 300)
    # tools/view: the offscreen picture of a small run (pvpython under xvfb-run), checked by its colours.
    add_test(NAME view_png
             COMMAND ${DENSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/xdmf/test_view.py $<TARGET_FILE:densus>
                     ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(view_png PROPERTIES TIMEOUT 300)
  endif()
endif()

if(DENSUS_BENCH)
  # The permeability tool and the solve benchmark need no Google Benchmark; the step, kernel and run benchmarks
  # are built when it is found (Debian libbenchmark-dev, which tools/setup installs).
  find_package(benchmark QUIET)
  add_executable(densus_permeability bench/pfv_permeability.cpp)
  target_link_libraries(densus_permeability PRIVATE densus_core densus_flow)
endif()
if(DENSUS_BENCH AND NOT benchmark_FOUND)
  message(WARNING "Google Benchmark not found: densus_bench, densus_bench_flow and densus_bench_solve are not built")
elseif(DENSUS_BENCH)
  add_executable(densus_bench bench/bench_step.cpp bench/bench_kernels.cpp bench/bench_run.cpp)
  target_link_libraries(densus_bench PRIVATE densus_core benchmark::benchmark)
  target_compile_definitions(densus_bench PRIVATE DENSUS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_executable(densus_bench_flow bench/bench_triangulation.cpp)
  target_link_libraries(densus_bench_flow PRIVATE densus_flow benchmark::benchmark)
  add_executable(densus_bench_solve bench/bench_pressure_solve.cpp)
  target_include_directories(densus_bench_solve PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(densus_bench_solve PRIVATE densus_flow Eigen3::Eigen ${CHOLMOD_LIBRARY})
  # METIS called directly (DENSUS_SOLVE_METIS: its options against CHOLMOD's call), when its header is there.
  find_path(METIS_INCLUDE_DIR metis.h)
  find_library(METIS_LIBRARY metis)
  if(METIS_INCLUDE_DIR AND METIS_LIBRARY)
    target_include_directories(densus_bench_solve PRIVATE ${METIS_INCLUDE_DIR})
    target_link_libraries(densus_bench_solve PRIVATE ${METIS_LIBRARY})
    target_compile_definitions(densus_bench_solve PRIVATE DENSUS_HAVE_METIS=1)
  endif()
endif()

if(DENSUS_FUZZ)
  # The parser alone, toml++ header-only so that its code is instrumented too (the Debian shared library
  # is not); libFuzzer with AddressSanitizer and UndefinedBehaviorSanitizer.
  add_executable(fuzz_scene tests/fuzz/fuzz_scene.cpp ecs/io/scene.cpp ecs/io/scene_schema.cpp ecs/io/scene_text.cpp)
  target_include_directories(fuzz_scene PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(fuzz_scene PRIVATE TOML_HEADER_ONLY=1)
  set(fuzz_flags -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_compile_options(fuzz_scene PRIVATE ${fuzz_flags})
  target_link_options(fuzz_scene PRIVATE ${fuzz_flags})
endif()
