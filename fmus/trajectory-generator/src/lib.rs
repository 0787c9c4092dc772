//! trajectory-generator
