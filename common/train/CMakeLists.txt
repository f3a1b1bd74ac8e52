aben_add_library(aben_train
  SOURCES history.cpp loss_plot.cpp attention_figure.cpp batching.cpp evaluate.cpp self_critical.cpp trainer.cpp
          features.cpp app.cpp listener_training.cpp
  LIBS aben_model aben_features aben_vision aben_data aben_text aben_metrics aben_sim aben_nn aben_util
       opencv_core opencv_imgproc opencv_imgcodecs Eigen3::Eigen nlohmann_json::nlohmann_json)
