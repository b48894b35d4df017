"""rrt-gpmp2's web side: the FastAPI service, the viser scene and the command line."""
