std_msgs/Header header
string query_id
sensor_msgs/Image image
sensor_msgs/RegionOfInterest target
sensor_msgs/RegionOfInterest source
