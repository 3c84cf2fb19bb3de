"""Feature pipeline: force-torque compensation, contact-frame projection, filtering, scaling."""
from vicdata.features.contact import contact_frame_wrench

__all__ = ["contact_frame_wrench"]
