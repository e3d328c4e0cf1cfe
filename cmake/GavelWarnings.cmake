# Warnings and sanitizers for project targets (never for dependencies).
function(gavel_target_options target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    # nvcc_wrapper passes host warnings through -Xcompiler.
    target_compile_options(${target} PRIVATE -Wall -Wextra)
    if(GAVEL_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
  if(GAVEL_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${GAVEL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${GAVEL_SANITIZE})
  endif()
endfunction()
