"""Pictures of poses (skeleton strips and animations) from joint positions."""
