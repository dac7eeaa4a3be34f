pub mod arms;
pub mod json;
