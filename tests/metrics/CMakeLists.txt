aben_add_test(metrics_golden_test SOURCES golden_test.cpp LIBS aben_metrics)
aben_add_test(metrics_unit_test
  SOURCES tokenizer_test.cpp ngram_test.cpp coco_metrics_test.cpp porter_stemmer_test.cpp wordnet_test.cpp meteor_test.cpp caption_io_test.cpp
  LIBS aben_metrics)
aben_add_test(metrics_referential_test SOURCES referential_success_test.cpp LIBS aben_metrics_referential)
aben_add_test(metrics_eval_cli_test SOURCES eval_cli_test.cpp LIBS aben_data aben_sim nlohmann_json::nlohmann_json)
add_dependencies(metrics_eval_cli_test aben-eval)
