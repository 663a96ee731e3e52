//! edm-plan
