//! The `/<run>/feedback` channel: protobuf message `windaxis.v1.Feedback` (the outputs of a
//! scenario's `[[feedback]]` blocks), written by hand with prost's derive macros to match
//! `proto/windaxis/v1/feedback.proto`; [`FEEDBACK_DESCRIPTOR`] is its serialized
//! `FileDescriptorSet`, checked by `tests/feedback_descriptor.rs`.

/// MCAP schema name of [`Feedback`].
pub const FEEDBACK_SCHEMA_NAME: &str = "windaxis.v1.Feedback";

/// Serialized `FileDescriptorSet` for `windaxis/v1/feedback.proto`.
pub static FEEDBACK_DESCRIPTOR: &[u8] = include_bytes!("../proto/windaxis_v1_feedback.binpb");

/// `windaxis.v1.FeedbackValue`.
#[derive(Clone, PartialEq, ::prost::Message)]
pub struct FeedbackValue {
    #[prost(string, tag = "1")]
    pub name: ::prost::alloc::string::String,
    #[prost(double, tag = "2")]
    pub value: f64,
}

/// `windaxis.v1.Feedback`.
#[derive(Clone, PartialEq, ::prost::Message)]
pub struct Feedback {
    #[prost(string, tag = "1")]
    pub run: ::prost::alloc::string::String,
    #[prost(double, tag = "2")]
    pub time_s: f64,
    #[prost(message, repeated, tag = "3")]
    pub blocks: ::prost::alloc::vec::Vec<FeedbackValue>,
}

impl Feedback {
    /// A message template for one run with these block names (values 0).
    pub fn new(run: &str, names: &[String]) -> Self {
        Feedback {
            run: run.to_string(),
            time_s: 0.0,
            blocks: names
                .iter()
                .map(|n| FeedbackValue {
                    name: n.clone(),
                    value: 0.0,
                })
                .collect(),
        }
    }

    /// Sets the time and the values (in block order; extra values are ignored) without
    /// allocating.
    #[inline]
    pub fn update(&mut self, time_s: f64, values: &[f64]) {
        self.time_s = time_s;
        for (b, v) in self.blocks.iter_mut().zip(values) {
            b.value = *v;
        }
    }
}
