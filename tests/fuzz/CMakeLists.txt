# Fuzz target for the JSON loaders (clang + libFuzzer; configure with -DDEM_FUZZ=ON).
add_executable(fuzz_json_loaders fuzz_json_loaders.cpp)
target_link_libraries(fuzz_json_loaders PRIVATE dem::core dem::calibrate dem::surrogate)
target_link_options(fuzz_json_loaders PRIVATE -fsanitize=fuzzer)
