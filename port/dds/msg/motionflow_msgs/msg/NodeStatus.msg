# Health of the motionflow controller node. Published on every state change and periodically,
# with latched QoS (reliable, transient local, keep last 1): a late subscriber gets the newest.
# Same layout as motionflow_msgs::msg::dds_::NodeStatus_ in port/dds/idl/motionflow_msgs.idl.

# Values of state.
uint8 BOOTING=0   # starting; model not loaded yet
uint8 WAITING=1   # model loaded; no (fresh) hand samples yet
uint8 RUNNING=2   # recognising and planning
uint8 HOLDING=3   # alive, output paused (stale or rejected input, operator hold)
uint8 FAULT=4     # stopped by an error; message says which

# stamp: when this status was taken.
std_msgs/Header header

uint8 state

# Id of the loaded model ("" while BOOTING).
string model_id

# Counters since the node started.
uint64 samples_received       # hand samples taken from the topic
uint64 rejected_samples       # failed validation (non-finite, bad stamp, out of order, ...)
uint64 dropped_samples        # lost in transport or discarded unprocessed (overload)
uint64 deadline_misses        # recognition or planning cycles that overran their period
uint64 intentions_published
uint64 plans_published

# Number of recent cycles the median / p99 / max below are computed over.
uint32 stats_window

# Cycle times in microseconds: the last cycle, and median / 99th percentile / max over the window.
float64 last_recognise_us
float64 median_recognise_us
float64 p99_recognise_us
float64 max_recognise_us
float64 last_plan_us
float64 median_plan_us
float64 p99_plan_us
float64 max_plan_us

# Human-readable detail (the reason of a FAULT or HOLDING); may be empty.
string message
