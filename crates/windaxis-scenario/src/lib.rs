//! windaxis-scenario: the file formats of docs/scenario-format.md.
//!
//! - [`load_aircraft`] / [`parse_aircraft`]: an aircraft file (TOML, every table
//!   `deny_unknown_fields`) validated and converted to SI as an [`AircraftSpec`];
//!   [`AircraftSpec::build`] compiles it into a
//!   [`windaxis_aero::aircraft::Aircraft`]`<`[`windaxis_aero::model::DerivativeModel`]`>`;
//! - [`write_aircraft`]: the spec written back (SI keys), keeping every source, provenance,
//!   method and note;
//! - [`load_scenario`] / [`parse_scenario`]: a scenario file validated against the aircraft
//!   file it names (loaded with [`load_aircraft`]) and converted to SI as a [`Scenario`];
//! - [`FileError`]: `FILE:LINE:COLUMN: FIELD: REASON`;
//! - [`campaign`]: sweeps, Monte Carlo samples (drawn with the pinned generators of [`rng`]),
//!   shards, sweep files and resuming an interrupted campaign's results table.
//!
//! No panics on user data: every problem of a file is a [`FileError`].

pub mod aircraft_file;
pub mod campaign;
pub mod case_dynamics;
pub mod check_case;
pub mod compare;
pub mod daveml_scenario;
pub mod daveml_trim;
pub mod driver;
mod earth_file;
pub mod error;
pub mod feedback_file;
pub mod field_path;
pub mod file_write;
pub mod initial;
mod initial_file;
mod input_kinds;
mod inputs_file;
pub mod modes;
pub mod modes_sweep;
pub mod nesc;
pub mod outputs;
pub use windaxis_core::rng;
pub mod run;
pub mod scenario;
pub mod scenario_file;
pub mod signals;
pub mod sinks;
pub mod step_check;
pub mod units;
pub mod vehicle;
mod wind_file;
mod write;

pub use aircraft_file::{
    AIRCRAFT_SCHEMA_VERSION, AircraftSpec, BlockSources, ControlSources, MAX_TRIG_POWER,
    ReferenceCondition, TERM_KEYS, TermUnit, default_control_limits, load_aircraft, parse_aircraft,
    si_term_key,
};
pub use error::FileError;
pub use scenario::Scenario;
pub use scenario_file::{
    SCENARIO_SCHEMA_VERSION, UtcTimeError, load_scenario, parse_scenario, parse_utc_time_ns,
};
pub use write::write_aircraft;
