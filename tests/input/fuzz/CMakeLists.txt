# libFuzzer targets of the mesh readers, one per format: fuzz_off, fuzz_obj, fuzz_ply, fuzz_stl (target
# foliate_fuzzers builds all four). Configured with -DFOLIATE_BUILD_FUZZERS=ON and clang; scripts/fuzz
# builds them into build-fuzz/ and runs them (docs/input.md, "Fuzzing and sanitizers").
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "foliate: FOLIATE_BUILD_FUZZERS needs clang, whose runtime has libFuzzer "
                      "(configure with -DCMAKE_CXX_COMPILER=clang++-14; Debian packages clang-14 libclang-rt-14-dev)")
endif()
set(sanitizers address,undefined)
set(fuzz_common -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)

# The readers are compiled here again with coverage instrumentation (fuzzer-no-link), which the
# foliate::input library built for the tool does not carry.
add_library(foliate_fuzz_readers OBJECT
  "${PROJECT_SOURCE_DIR}/src/foliate/input/off.cpp" "${PROJECT_SOURCE_DIR}/src/foliate/input/obj.cpp"
  "${PROJECT_SOURCE_DIR}/src/foliate/input/ply.cpp" "${PROJECT_SOURCE_DIR}/src/foliate/input/stl.cpp")
target_compile_options(foliate_fuzz_readers PRIVATE -fsanitize=fuzzer-no-link,${sanitizers} ${fuzz_common})
target_link_libraries(foliate_fuzz_readers PRIVATE foliate::core foliate_warnings)

add_custom_target(foliate_fuzzers)
foreach(format off obj ply stl)
  add_executable(fuzz_${format} fuzz_reader.cpp $<TARGET_OBJECTS:foliate_fuzz_readers>)
  target_compile_definitions(fuzz_${format} PRIVATE FOLIATE_FUZZ_FORMAT="${format}")
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,${sanitizers} ${fuzz_common})
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,${sanitizers})
  target_link_libraries(fuzz_${format} PRIVATE foliate::core foliate_warnings)
  add_dependencies(foliate_fuzzers fuzz_${format})
endforeach()
