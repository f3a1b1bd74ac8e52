aben_add_library(aben_metrics
  SOURCES tokenizer.cpp ngram.cpp bleu.cpp rouge.cpp cider.cpp corpus.cpp
          porter_stemmer.cpp wordnet.cpp meteor.cpp caption_io.cpp report.cpp
  LIBS aben_util stemmer Threads::Threads nlohmann_json::nlohmann_json)

# The referential check on scored items (sim types), kept out of aben_metrics.
aben_add_library(aben_metrics_referential
  SOURCES referential_success.cpp scene_targets.cpp
  LIBS aben_metrics aben_sim aben_data)
