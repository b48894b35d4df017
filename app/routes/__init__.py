"""The API's routers, one per resource, mounted under ``/api`` by ``app.main.create_app``."""

from . import health, mazes, plan, planners, simulate

ROUTERS = [health.router, planners.router, mazes.router, plan.router, simulate.router]
