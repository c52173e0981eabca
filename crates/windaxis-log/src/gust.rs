//! The `/<run>/gust` channel: protobuf message `windaxis.v1.Gust`, written by hand with prost's
//! derive macros to match `proto/windaxis/v1/gust.proto`; [`GUST_DESCRIPTOR`] is its serialized
//! `FileDescriptorSet` (with the imported state.proto), checked by `tests/gust_descriptor.rs`.

use crate::proto::{BodyXyz, Ned};

/// MCAP schema name of [`Gust`].
pub const GUST_SCHEMA_NAME: &str = "windaxis.v1.Gust";

/// Serialized `FileDescriptorSet` for `windaxis/v1/gust.proto` and its import.
pub static GUST_DESCRIPTOR: &[u8] = include_bytes!("../proto/windaxis_v1_gust.binpb");

/// One sample of the disturbance a run flies through (SI; NED and body FRD axes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GustSample {
    pub time_s: f64,
    /// Gust + turbulence part of the wind, NED, m/s.
    pub velocity_ned_mps: [f64; 3],
    /// Its time rate at a fixed point, NED, m/s².
    pub rate_ned_mps2: [f64; 3],
    /// Sensed air-mass rotation ω_g (ω_air = ω_b − ω_g), body axes, rad/s.
    pub rotation_body_rps: [f64; 3],
    /// The whole wind at the vehicle, NED, m/s.
    pub wind_ned_mps: [f64; 3],
}

/// `windaxis.v1.Gust`.
#[derive(Clone, PartialEq, ::prost::Message)]
pub struct Gust {
    #[prost(string, tag = "1")]
    pub run: ::prost::alloc::string::String,
    #[prost(double, tag = "2")]
    pub time_s: f64,
    #[prost(message, optional, tag = "3")]
    pub velocity_ned_mps: ::core::option::Option<Ned>,
    #[prost(message, optional, tag = "4")]
    pub rate_ned_mps2: ::core::option::Option<Ned>,
    #[prost(message, optional, tag = "5")]
    pub rotation_body_rps: ::core::option::Option<BodyXyz>,
    #[prost(message, optional, tag = "6")]
    pub wind_ned_mps: ::core::option::Option<Ned>,
}

impl Gust {
    /// A message template for one run.
    pub fn new(run: &str) -> Self {
        let mut m = Gust {
            run: run.to_string(),
            ..Default::default()
        };
        m.update_from(&GustSample::default());
        m
    }

    /// Copies `s` into this message without allocating.
    #[inline]
    pub fn update_from(&mut self, s: &GustSample) {
        let ned = |[north, east, down]: [f64; 3]| Some(Ned { north, east, down });
        self.time_s = s.time_s;
        self.velocity_ned_mps = ned(s.velocity_ned_mps);
        self.rate_ned_mps2 = ned(s.rate_ned_mps2);
        let [x, y, z] = s.rotation_body_rps;
        self.rotation_body_rps = Some(BodyXyz { x, y, z });
        self.wind_ned_mps = ned(s.wind_ned_mps);
    }
}
