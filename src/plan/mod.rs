//! Speed planning by temporal optimisation (paper section 6).
