find_package(Boost REQUIRED)
imgiv_add_module(NAME core
  SOURCES
    src/key.cpp
    src/so3_jacobians.cpp
    src/rot3.cpp
    src/pose3.cpp
    src/revision.cpp
    src/values.cpp
    src/noise_model.cpp
    src/robust_loss.cpp
    src/row_info.cpp
    src/factor.cpp
    src/factor_graph.cpp
    src/sparse_linear_system.cpp
    src/cholmod_factorization.cpp
    src/selected_inverse.cpp
    src/selected_inverse_reads.cpp
    src/interleaved_kernels.cpp
    src/dense_product_kernels.cpp
    src/vector_isa.cpp
    src/marginals.cpp
    src/nonlinear_optimizer.cpp
    src/linear_prior_factor.cpp
    src/schur_marginalization.cpp
    src/fixed_lag_smoother.cpp
    src/chi_square.cpp
    src/geodesy.cpp
  DEPENDS Eigen3::Eigen CHOLMOD::CHOLMOD
  PRIVATE_DEPENDS Boost::headers)
imgiv_package_dependency(Boost)
# The vector kernels must not contract products and sums into FMAs: target("avx512f") enables
# FMA, and GCC's default -ffp-contract=fast would fuse them, so that the ISAs' results would
# differ in their last bits (the tests of bit-identity between ISAs check this).
set_source_files_properties(src/interleaved_kernels.cpp src/dense_product_kernels.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# imgiv/core/version.h, from project()'s version, in the build tree and installed beside the
# other headers.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/imgiv/core/version.h @ONLY)
target_include_directories(imgiv_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/imgiv/core/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/imgiv/core)
