aben_add_test(train_history_test
  SOURCES history_test.cpp attention_figure_test.cpp
  LIBS aben_train opencv_imgcodecs)
