# Every program answers --help with its usage on stdout and exit 0 (README: every command has
# --help).
# SPDX-License-Identifier: MIT
set(PFR_HELP_CHECK [=[out=$("$0" --help) && printf '%s\n' "$out" | grep -q '[Uu]sage']=])
foreach(prog pfr pfr-mcu pfr-plant pfr-pil pfr-bench-sil pfr-bench-lcm pfr-bench-merge pfr-bench-path
             pfr-bench-plant pfr-bench-report)
  if(TARGET ${prog})
    add_test(NAME help.${prog} COMMAND sh -c "${PFR_HELP_CHECK}" $<TARGET_FILE:${prog}>)
  endif()
endforeach()
foreach(script netns-run bench.sh install-deps.sh pil-profile)
  add_test(NAME help.${script} COMMAND sh -c "${PFR_HELP_CHECK}" ${PROJECT_SOURCE_DIR}/tools/${script})
endforeach()

# --version: the project's version (and its git commit) on stdout, exit 0 (issue 12: provenance).
set(PFR_VERSION_CHECK [=[out=$("$0" --version) && printf '%s\n' "$out" | grep -q "$1"]=])
foreach(prog pfr pfr-mcu pfr-plant pfr-pil pfr-bench-sil pfr-bench-lcm pfr-bench-merge pfr-bench-path
             pfr-bench-plant pfr-bench-report)
  if(TARGET ${prog})
    add_test(NAME version.${prog}
             COMMAND sh -c "${PFR_VERSION_CHECK}" $<TARGET_FILE:${prog}> "${prog} ${PROJECT_VERSION}")
  endif()
endforeach()
