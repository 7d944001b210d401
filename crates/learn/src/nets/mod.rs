//! Networks and their arithmetic: the MLP (candle tensors), Adam, the device, and the two
//! update backends of the M3DDPG learner: candle's graph and the hand-written CPU path.

pub(crate) mod adam;
pub(crate) mod backend;
pub(crate) mod candle_update;
pub(crate) mod cpu_mlp;
pub mod device;
pub(crate) mod native_update;
pub mod network;
