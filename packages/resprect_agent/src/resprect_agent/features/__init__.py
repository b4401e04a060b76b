"""Visual observations: MVP's MAE ViT or a weight-free CNN, combined over frames by Flare."""

from resprect_agent.features.checkpoint import (
    build_mvp_vit,
    load_mvp_checkpoint,
    read_mvp_state_dict,
    save_mvp_checkpoint,
)
from resprect_agent.features.encoders import (
    ENCODER_NAMES,
    Encoder,
    FrameEncoder,
    make_encoder,
    small_encoder,
    vit_encoder,
)
from resprect_agent.features.flare import FlareHistory, flare_dim
from resprect_agent.features.vit import VIT_SHAPES, VisionTransformer, ViTShape
from resprect_agent.features.wrappers import (
    FlareObservation,
    FlareVectorObservation,
    flare_observation_space,
)

__all__ = [
    "ENCODER_NAMES",
    "VIT_SHAPES",
    "Encoder",
    "FlareHistory",
    "FlareObservation",
    "FlareVectorObservation",
    "FrameEncoder",
    "ViTShape",
    "VisionTransformer",
    "build_mvp_vit",
    "flare_dim",
    "flare_observation_space",
    "load_mvp_checkpoint",
    "make_encoder",
    "read_mvp_state_dict",
    "save_mvp_checkpoint",
    "small_encoder",
    "vit_encoder",
]
