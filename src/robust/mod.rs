//! Section 4 of the paper: model-free LQ-RL against model-based LQ under neglected dynamics.
