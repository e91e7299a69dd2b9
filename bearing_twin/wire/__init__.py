"""The twin's wire format: the topic table (msg_config/topics.yaml) and the packing of samples into ROS
messages, shared by the nodes (bearing_twin.ros) and the bags (bearing_twin.bags).

The message classes come from the ROS message packages; rclpy itself is loaded only for a QoS profile.
"""
