# Fuzz harnesses of the input parsers (scene TOML, --set, checkpoints, campaign files). With -DCOUETTE_FUZZ=ON
# (clang; see scripts/fuzz.sh) each becomes a libFuzzer binary under ASan and UBSan; in every
# build each is also linked with a small main that replays its corpus, so that the `fuzz` ctest
# keeps every input that once crashed it (crash inputs are in the corpus) passing without clang.
set(COUETTE_FUZZ_HARNESSES fuzz_scene fuzz_set fuzz_checkpoint fuzz_campaign)
foreach(h IN LISTS COUETTE_FUZZ_HARNESSES)
  if(COUETTE_FUZZ)
    add_executable(${h} ${h}.cpp)
    target_link_libraries(${h} PRIVATE couette_sim couette_campaign_file)
    target_link_options(${h} PRIVATE -fsanitize=fuzzer)
  endif()
  add_executable(${h}_replay ${h}.cpp replay_main.cpp)
  target_link_libraries(${h}_replay PRIVATE couette_sim couette_campaign_file)
  add_test(NAME fuzz_replay_${h} COMMAND ${h}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
  set_tests_properties(fuzz_replay_${h} PROPERTIES LABELS fuzz TIMEOUT 120 ENVIRONMENT "${COUETTE_TEST_ENV}")
endforeach()
