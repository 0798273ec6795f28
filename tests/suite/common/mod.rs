//! What the integration tests share: the harness that runs the binary and makes scratch
//! folders, independent references (the orbit equation, EXR expectations) and the Python
//! oracles.

pub mod exr;
pub mod harness;
pub mod oracle;
pub mod orbit;
