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
# written by RenderRGBD
RGB = "rgb"  # (H, W, 3) uint8
DEPTH = "depth"  # (H, W, 1) float32, metres
SEMANTIC_GT = "semantic_gt"  # (H, W) int64, ids of torchnav.categories
INSTANCE_GT = "instance_gt"  # (H, W) int64, 0 = no object
# written by the perception stage
SEMANTIC = "semantic"  # (H, W) int64 category id per pixel (Detect)
LOCAL_MAP = "local_map"  # (4 + 16, M, M) float32 (SemanticMap)
MAP_ORIGIN = "local_map_origin"  # (2,) float32: world x, y of local map cell (0, 0)'s corner
# written by the navigation stage
GOAL = "goal"  # (2,) float32 in [0, 1]^2: long-term goal as (row, col) fraction of local_map
GOAL_WORLD = "goal_world"  # (2,) float32: the long-term goal in world x, y (m)
GOAL_DISTANCE = "goal_distance"  # () float32: planner's map distance (m) to its goal, inf
MACRO_STEPS = "macro_steps"  # () int64: low-level steps executed in the last macro step
