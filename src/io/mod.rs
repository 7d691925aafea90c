//! The I/O layer: problem files in, summaries (JSON), time histories (CSV) and the design
//! studies' evaluation records out.
//!
//! - `reader`: typed values from TOML tables, with errors that name the key;
//! - `schema`: the tables and keys of the problem format;
//! - `problem`: a problem file to a `Study`; `design`: its `[design]` table to a
//!   `DesignProblem`;
//! - `output`: `summary.json`, CSV histories; `output_dir`: a folder that appears whole;
//! - `replay`: `evaluations.jsonl`, the record a design study replays on its next run;
//! - `writer`: a study back to a problem file; `check`: what the tool understood of one, in
//!   words.

pub mod check;
pub mod design;
pub mod excitation;
mod load_case;
pub mod output;
pub mod output_dir;
pub mod problem;
pub mod reader;
pub mod replay;
pub mod schema;
pub mod writer;
