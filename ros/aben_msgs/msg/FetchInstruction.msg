std_msgs/Header header      # the query's header, unchanged
string query_id
string instruction
float32 log_probability
string model_id
