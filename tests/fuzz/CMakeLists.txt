# libFuzzer targets of the plain-text readers (make fuzz; docs/reliability.md, "Fuzzing"). Built
# only with clang and -DSEAPKM_FUZZ=ON, which compiles the library with
# -fsanitize=fuzzer-no-link,address,undefined.
foreach(target fuzz_text_model fuzz_text_samples fuzz_model_yaml)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE seapkm)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
