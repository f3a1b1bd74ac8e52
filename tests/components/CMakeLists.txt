# Unit tests of the components' pure steps (process(), make_query, MetricsCore, WorkShare).
aben_add_test(component_test SOURCES component_test.cpp work_share_test.cpp in_flight_test.cpp batch_wait_test.cpp
  LIBS aben_component)
# fixtures.hpp makes tiny models and backbones: every test that includes it links model, text, vision.
aben_add_test(capture_test SOURCES capture_test.cpp
  LIBS aben_capture aben_data aben_sim aben_model aben_text aben_vision opencv_videoio)
aben_add_test(metrics_component_test SOURCES metrics_component_test.cpp
  LIBS aben_metrics_component aben_capture aben_data aben_metrics aben_model aben_text aben_vision)
aben_add_test(encoder_test SOURCES encoder_test.cpp
  LIBS aben_encoder aben_capture aben_features aben_vision aben_data aben_model aben_text)
aben_add_test(decoder_test SOURCES decoder_test.cpp
  LIBS aben_decoder aben_encoder aben_capture aben_vision aben_data aben_model aben_text)
aben_add_test(gateway_conversion_test SOURCES gateway_conversion_test.cpp LIBS aben_gateway)
