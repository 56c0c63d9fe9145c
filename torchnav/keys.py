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
