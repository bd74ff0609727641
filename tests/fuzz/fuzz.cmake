# Fuzz targets of the request model (label fuzz). The main build may use gcc, so the fuzzers
# are compiled by a custom command that invokes clang directly on the api sources plus one
# fuzz file, with -fsanitize=fuzzer,address,undefined. Without clang the tests still exist and
# fail, saying why, so a CI run without clang cannot pass silently.
if(CMAKE_C_COMPILER_ID STREQUAL "Clang")
  set(NC_FUZZ_CLANG ${CMAKE_C_COMPILER})
else()
  find_program(NC_FUZZ_CLANG NAMES clang clang-18 clang-17 clang-16 clang-15 clang-14)
endif()
if(NC_FUZZ AND NOT NC_FUZZ_CLANG)
  message(FATAL_ERROR "NC_FUZZ=ON needs clang with libFuzzer (clang, libclang-rt-dev)")
endif()

set(NC_FUZZ_DIR ${PROJECT_SOURCE_DIR}/tests/fuzz)
set(NC_FUZZ_TARGETS query json patch)
set(NC_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz.* test runs")

if(NC_FUZZ_CLANG)
  file(GLOB NC_FUZZ_API_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/api/*.c)
  set(NC_FUZZ_CFLAGS -std=c11 -D_GNU_SOURCE -g -O1 -fno-omit-frame-pointer
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
      -I${PROJECT_SOURCE_DIR}/api -I${NC_FUZZ_DIR})
  foreach(inc ${CJSON_INCLUDE_DIRS})
    list(APPEND NC_FUZZ_CFLAGS -I${inc})
  endforeach()
  set(NC_FUZZ_LIBS ${CJSON_LINK_LIBRARIES})
  if(NOT NC_FUZZ_LIBS)
    set(NC_FUZZ_LIBS -lcjson)
  endif()
  set(NC_FUZZ_BINS)
  foreach(t ${NC_FUZZ_TARGETS})
    set(bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz/fuzz_${t})
    add_custom_command(
      OUTPUT ${bin}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/fuzz
      COMMAND ${NC_FUZZ_CLANG} ${NC_FUZZ_CFLAGS} ${NC_FUZZ_API_SOURCES} ${NC_FUZZ_DIR}/fuzz_${t}.c
              ${NC_FUZZ_LIBS} -lm -o ${bin}
      DEPENDS ${NC_FUZZ_API_SOURCES} ${NC_FUZZ_DIR}/fuzz_${t}.c ${NC_FUZZ_DIR}/fuzz_common.h
              ${PROJECT_SOURCE_DIR}/api/nc_params.h ${PROJECT_SOURCE_DIR}/api/api_limits.h
              ${PROJECT_SOURCE_DIR}/api/api_int.h
      COMMENT "clang libFuzzer target fuzz_${t}"
      VERBATIM)
    list(APPEND NC_FUZZ_BINS ${bin})
  endforeach()
  add_custom_target(nc_fuzzers ALL DEPENDS ${NC_FUZZ_BINS})
endif()

foreach(t ${NC_FUZZ_TARGETS})
  if(t STREQUAL "query")
    set(dict -DDICT=${NC_FUZZ_DIR}/query.dict)
  else()
    set(dict -DDICT=${NC_FUZZ_DIR}/json.dict)
  endif()
  if(NC_FUZZ_CLANG)
    add_test(NAME fuzz.${t}
             COMMAND ${CMAKE_COMMAND} -DFUZZER=${CMAKE_CURRENT_BINARY_DIR}/fuzz/fuzz_${t}
                     -DCORPUS=${NC_FUZZ_DIR}/corpus/${t} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/fuzz/run_${t}
                     ${dict} -DSECONDS=${NC_FUZZ_SECONDS} -P ${NC_FUZZ_DIR}/scripts/run_fuzz.cmake)
    set_tests_properties(fuzz.${t} PROPERTIES TIMEOUT 120)
  else()
    add_test(NAME fuzz.${t}
             COMMAND ${CMAKE_COMMAND} "-DMISSING=clang with libFuzzer was not found at configure time; install clang and libclang-rt-dev, then re-run cmake"
                     -P ${NC_FUZZ_DIR}/scripts/run_fuzz.cmake)
  endif()
  set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz)
endforeach()
