# ICU (libicu-dev) gives the Unicode data BERT's tokenizer needs: categories, lowercasing, NFD.
find_package(ICU 70 REQUIRED COMPONENTS uc)

aben_add_library(aben_text
  SOURCES unicode.cpp vocab.cpp tokenizer.cpp wordpiece_trainer.cpp embedding_io.cpp
          word_vocab.cpp skipgram.cpp sentence_codec.cpp wordnet.cpp
          subword_vectors.cpp
  LIBS aben_util ICU::uc Eigen3::Eigen)
