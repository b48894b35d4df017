"""rrt-gpmp2: GPMP2 global planning on gtsam with RRT local re-planning on OMPL.

The library knows nothing of the web: plain data in (a maze grid, points, parameters), plain
data out (path, metrics and a trace of events).
"""

__version__ = "0.1.0"
