"""ROS 2 adapters of the twin: nodes, their parameters, a process launcher.

Thin by design: parameters in, messages out. The physics lives in bearing_twin.model, the signal
analysis in bearing_twin.analysis, the topic table and message packing in bearing_twin.wire; nothing
here computes either.
"""
