# Warnings and sanitizers for project targets (never for dependencies).
# gavel_target_options(target [KERNELS]): KERNELS marks a target that compiles the Kokkos kernels;
# GAVEL_NATIVE applies to those only. The analysis module (Eigen) stays generic: Eigen's AVX-512
# paths trip GCC 12's -Wmaybe-uninitialized, and no Eigen type crosses into a kernels target, so
# the two instruction sets never meet in one interface.
function(gavel_target_options target)
  cmake_parse_arguments(_gto "KERNELS" "" "" ${ARGN})
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    # nvcc_wrapper passes host warnings through -Xcompiler.
    target_compile_options(${target} PRIVATE -Wall -Wextra)
    # Value-safe: no errno from sqrt and no FP traps assumed (gavel never enables them), so the
    # branch-free contact law vectorises (kernels/PairPass.hpp, PairFunctor); no reassociation and no
    # contraction, so results keep their bits (docs/benchmarks.md).
    target_compile_options(${target} PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
    if(_gto_KERNELS AND GAVEL_NATIVE AND NOT "CUDA" IN_LIST GAVEL_BACKENDS)
      # wider SIMD for the pair pass; with contraction off the results keep their bits
      # (the determinism probe gives the same hash as a generic x86-64 build)
      target_compile_options(${target} PRIVATE -march=native)
    endif()
    if(GAVEL_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
  if("CUDA" IN_LIST GAVEL_BACKENDS AND NOT GAVEL_CUDA_FMA)
    # no contraction of a*b+c into FMA on the device: the same IEEE operations as the host, so
    # host and device trajectories agree bit for bit until the energy sums (whose order differs)
    # matter (tests/unit/BackendConsistencyTest.cpp; docs/gpu.md, "Device builds"). Its cost has
    # not been measured on its own
    target_compile_options(${target} PRIVATE --fmad=false)
  endif()
  if(GAVEL_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${GAVEL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${GAVEL_SANITIZE})
  endif()
endfunction()
