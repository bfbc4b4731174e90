# The array as the array controller sees it, on `array/status` (latched; on change and
# 1 Hz). subarrays[i] is on source when every one of its antennas is (subarray_on_source).

std_msgs/Header header
ArrayAntenna[] antennas
string[] subarrays
bool[] subarray_on_source
