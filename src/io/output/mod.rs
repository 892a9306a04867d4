//! Writing a run's files: the sheet as SVG, its PNG preview and PDF, the flattened OBJ and the
//! JSON report, all together and atomically.

pub mod atomic;
pub mod export;
pub mod obj_out;
pub mod pdf;
pub mod png;
pub mod preview;
pub mod report;
pub mod svg;
