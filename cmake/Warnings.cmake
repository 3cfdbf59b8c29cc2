# Warnings apply to our own targets only; third-party headers come in as SYSTEM.
function(semexp_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(SEMEXP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
