"""Launch files, parameter YAML, the pip-only runner, the rosbag recorder and the analysis reports of the VLA pointing graph."""
