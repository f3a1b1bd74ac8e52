aben_add_test(vision_preprocess_test SOURCES preprocess_test.cpp LIBS aben_vision)
aben_add_test(vision_native_cnn_test SOURCES native_cnn_test.cpp LIBS aben_vision)
aben_add_test(vision_backbone_trainer_test SOURCES backbone_trainer_test.cpp LIBS aben_vision)
aben_add_test(vision_dnn_backbone_test SOURCES dnn_backbone_test.cpp LIBS aben_vision)
aben_add_test(vision_backbone_options_test SOURCES backbone_options_test.cpp LIBS aben_vision CLI11::CLI11)

# ResNet-50 exported from torchvision, read by OpenCV DNN: equal features, then trained on and
# served over DDS (resnet50_test.py; skipped with the reason when python3-torch is missing).
set(resnet50_work "${CMAKE_BINARY_DIR}/test-resnet50")
set(resnet50_test /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/resnet50_test.py"
    --bin "${CMAKE_BINARY_DIR}/bin" --work "${resnet50_work}")
add_test(NAME resnet50_export COMMAND ${resnet50_test} export)
add_test(NAME resnet50_features_equal_torchvision COMMAND ${resnet50_test} features)
add_test(NAME resnet50_train_and_serve COMMAND ${resnet50_test} pipeline)
set_tests_properties(resnet50_export PROPERTIES FIXTURES_SETUP aben_resnet50 LABELS integration TIMEOUT 300
  SKIP_RETURN_CODE 77 ENVIRONMENT "CYCLONEDDS_URI=${ABEN_CYCLONEDDS_URI}")
set_tests_properties(resnet50_features_equal_torchvision resnet50_train_and_serve PROPERTIES
  FIXTURES_REQUIRED aben_resnet50 LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77
  ENVIRONMENT "CYCLONEDDS_URI=${ABEN_CYCLONEDDS_URI}")
