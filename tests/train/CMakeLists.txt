aben_add_test(train_history_test
  SOURCES history_test.cpp attention_figure_test.cpp
  LIBS aben_train opencv_imgcodecs)

aben_add_test(train_trainer_test
  SOURCES trainer_test.cpp evaluate_test.cpp self_critical_test.cpp
  LIBS aben_train aben_vision aben_data opencv_imgcodecs
  TIMEOUT 200)
add_dependencies(train_trainer_test aben-viz)

aben_add_test(train_bert_embedding_test
  SOURCES bert_embedding_test.cpp
  LIBS aben_train aben_vision aben_data aben_subword_vectors_tool
  TIMEOUT 200)

aben_add_test(train_listener_test
  SOURCES listener_training_test.cpp
  LIBS aben_train aben_vision aben_data opencv_imgcodecs
  TIMEOUT 200)
add_dependencies(train_listener_test aben-listener-train)
