"""TensorDict keys: the contract between pipeline stages, named once here.

>>> from torchnav import keys
>>> keys.RGB
'rgb'
"""

# written by the env
POSE = "pose"  # (3,) float32: x, y (m), yaw (rad); possibly noisy
GOAL_CATEGORY = "goal_category"  # () int64, 0..5 index into categories.GOAL_CATEGORIES
FLOOR_HEIGHT = "floor_height"  # () float32: height (m) of the floor under the agent
STOREY = "storey"  # () int64: index of the storey the agent is on
ACTION = "action"  # () int64 in {0 stop, 1 forward, 2 left, 3 right}
# evaluation quantities (privileged: for metrics and rewards, never for policies)
DISTANCE_TO_GOAL = "distance_to_goal"  # () float32: geodesic m to the success region
SUCCESS = "success"  # () bool: stop called inside the success region
PATH_LENGTH = "path_length"  # () float32: metres travelled in this episode
EPISODE_STEPS = "episode_steps"  # () int64: low-level steps taken in this episode
COLLIDED = "collided"  # () bool: the last forward move was blocked
EPISODE_INDEX = "episode_index"  # () int64: index of the episode in its source
START_DISTANCE = "start_distance"  # () float32: geodesic m from the start (SPL's l)
# written by RenderRGBD
RGB = "rgb"  # (H, W, 3) uint8
DEPTH = "depth"  # (H, W, 1) float32, metres
SEMANTIC_GT = "semantic_gt"  # (H, W) int64, ids of torchnav.categories
INSTANCE_GT = "instance_gt"  # (H, W) int64, 0 = no object
# written by Detect
SEMANTIC = "semantic"  # (H, W) int64 detected category ids (BACKGROUND = nothing)
# written by SemanticMap
LOCAL_MAP = "local_map"  # (K, M, M) uint8 0/1, K = 4 + 16: the agent's local window
GLOBAL_MAP = "global_map"  # (4, M, M) uint8: first 4 channels of the 2M global map, 2x max-pooled
STAIR_MAP = "stair_map"  # (M, M) uint8: stair obstacles near the agent (augmentation on)
EXPLORED_AREA = "explored_area"  # () float32 m^2: explored cells of the full global map
HEIGHT_MAP = "height_map"  # (2, M, M) float32 m: max height, local window and pooled global
# written by RemappingMask, read by SemanticMap
MAP_CLEARED = "map_cleared"  # () bool: start a fresh map this step (the agent stayed on stairs)
# written by MapObservation
MAP_STD = "map_std"  # (24, M, M) float32: local 4 + pooled global 4 + 16 semantic
MAP_RGB = "map_rgb"  # (3, M, M) uint8: the compressed map as one RGB image
ORIENTATION = "orientation"  # () int64: heading bin, 72 bins of 5 degrees
MAP_ORIGIN = "local_map_origin"  # (2,) float32: world x, y of local map cell (0, 0)'s corner
GLOBAL_MAP_ORIGIN = "global_map_origin"  # (2,) float32: ... of the global map's cell (0, 0)
# written by the navigation stage
GOAL = "goal"  # (2,) float32 in [0, 1]^2: long-term goal as (row, col) fraction of local_map
GOAL_WORLD = "goal_world"  # (2,) float32: the long-term goal in world x, y (m)
PLAN_GOAL_CELLS = "plan_goal_cells"  # (M, M) bool: the planner's goal cells (expose_plan)
PLAN_FIELD = "plan_field"  # (M, M) float32: its distance field (m) to them (expose_plan)
GOAL_DISTANCE = "goal_distance"  # () float32: planner's map distance (m) to its goal, inf
MACRO_STEPS = "macro_steps"  # () int64: low-level steps executed in the last macro step
# written by the policy stage
GOAL_INDEX = "goal_index"  # () int64: discrete / frontier action (index of a candidate goal)
FRONTIER_GOALS = "frontier_goals"  # (K, 2) float32: top-K frontier goals, (row, col) fractions
FRONTIER_FEATURES = "frontier_features"  # (K, 4) float32: goal row, col, log size, distance
FRONTIER_MASK = "frontier_mask"  # (K,) bool: which frontier slots hold a candidate
HIDDEN = "hidden"  # (F,) float32: the actor-critic trunk's features
