aben_add_test(text_tokenizer_test
  SOURCES unicode_test.cpp vocab_test.cpp tokenizer_test.cpp wordpiece_golden_test.cpp
  LIBS aben_text nlohmann_json::nlohmann_json)

aben_add_test(text_tokenize_tool_test
  SOURCES tokenize_tool_test.cpp
  LIBS aben_tokenize_tool)
add_dependencies(text_tokenize_tool_test aben-tokenize)

aben_add_test(text_trainer_test
  SOURCES wordpiece_trainer_test.cpp
  LIBS aben_text)

aben_add_test(text_embedding_io_test
  SOURCES embedding_io_test.cpp
  LIBS aben_text)

aben_add_test(text_skipgram_test
  SOURCES skipgram_test.cpp
  LIBS aben_text)

aben_add_test(text_sentence_codec_test
  SOURCES sentence_codec_test.cpp
  LIBS aben_text)

aben_add_test(text_wordnet_test
  SOURCES wordnet_test.cpp
  LIBS aben_text)

aben_add_test(text_subword_vectors_test
  SOURCES subword_vectors_test.cpp
  LIBS aben_text)

aben_add_test(text_subword_vectors_tool_test
  SOURCES subword_vectors_tool_test.cpp
  LIBS aben_subword_vectors_tool)
add_dependencies(text_subword_vectors_tool_test aben-subword-vectors)
