//! Calm-water (open-water) resistance at model scale: the ITTC-1957 friction line with a form
//! factor, and the Holtrop-Mennen (1982) statistical method, the default estimate.

pub mod holtrop_mennen_1982;
pub mod ittc57;
