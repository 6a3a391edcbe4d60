# The recognised intention of the human partner, published once per recognition cycle.
# Same layout as motionflow_msgs::msg::dds_::Intention_ in port/dds/idl/motionflow_msgs.idl.

# stamp: time of the newest hand sample the estimate used; frame_id: frame of the hand samples
# (and of goal).
std_msgs/Header header

# Id of the model; cluster k below is cluster k of that model.
string model_id

# +1 per published intention (a gap means a lost message).
uint32 sequence_number

# Hand samples the estimate rests on (fill of the recognition window).
uint32 sample_count

# Posterior probability of each cluster (motion class); sums to 1. Empty before the first estimate.
float64[] probabilities

# Index of the most probable cluster; -1 = no estimate yet.
int32 most_likely

# probabilities[most_likely]; 0 when most_likely == -1.
float64 confidence

# True when goal holds an estimate.
bool goal_valid

# Estimated final position of the robot end effector (m), in header.frame_id.
geometry_msgs/Point goal
