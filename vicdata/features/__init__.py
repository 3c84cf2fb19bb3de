"""Feature pipeline: force-torque compensation, contact-frame projection, filtering, scaling."""
from vicdata.features.contact import contact_frame_wrench
from vicdata.features.pipeline import FeaturePipeline, PipelineError, normalize

__all__ = ["contact_frame_wrench", "FeaturePipeline", "PipelineError", "normalize"]
