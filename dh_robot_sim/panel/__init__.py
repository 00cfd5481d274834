"""
dh_sim_panel, the browser panel: a client of a running dh_sim_node, in rooms of its own.

``controls`` and ``viewer`` (what the page shows, as plain data, and markers drawn in a
viser scene) and ``page`` (the layout and its editors) never import rclpy; ``node`` is
the panel's thin ROS side and its ``main``.
"""
