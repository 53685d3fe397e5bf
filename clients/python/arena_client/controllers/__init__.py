"""The paper's controllers in Python (section 5.1): the four basis behaviours, the crumb lists, and the Random,
Directed and Ant compositions, twins of clients/cpp/controllers.  Run one with
``python -m arena_client.controllers --type ant --server HOST:PORT --seed N``."""
from .behaviours import (Command, FollowHeading, Frustration, FrustrationParams, MotionParams, Percept, RandomWalk,
                         SteerToAvoid, front_range, wrap, RANDOM_WALK_STREAM)
from .controller import AntParams, Controller, ControllerParams, ControllerStats, Kind, Output, parse_kind
from .crumbs import GlobalCrumbs, circular_mean

__all__ = ["Command", "FollowHeading", "Frustration", "FrustrationParams", "MotionParams", "Percept", "RandomWalk",
           "SteerToAvoid", "front_range", "wrap", "RANDOM_WALK_STREAM", "AntParams", "Controller",
           "ControllerParams", "ControllerStats", "Kind", "Output", "parse_kind", "GlobalCrumbs", "circular_mean"]
