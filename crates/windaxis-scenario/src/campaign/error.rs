//! Why a campaign cannot be set up, resumed or merged: one error type for the campaign layer,
//! each kind with the context a user needs (the argument as written, the file and line).

use crate::field_path::FieldPathError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampaignError {
    /// A varied field path, or a value it cannot take.
    #[error(transparent)]
    Field(#[from] FieldPathError),
    /// A `--sweep`, `--vary`, `--metric` or `--shard` argument as written and what is wrong
    /// with it.
    #[error("`{spec}`: {reason}")]
    Spec { spec: String, reason: String },
    /// A range, distribution or campaign that cannot be flown as described.
    #[error("{0}")]
    Definition(String),
    /// A results table or campaign-identity file, at a line when one is to blame.
    #[error("{file}{}: {reason}", line.map_or(String::new(), |l| format!(":{l}")))]
    Table {
        file: String,
        line: Option<usize>,
        reason: String,
    },
    /// Shard tables that are not together one campaign's.
    #[error("{0}")]
    Shards(String),
}

impl CampaignError {
    pub(crate) fn spec(spec: &str, reason: impl Into<String>) -> Self {
        CampaignError::Spec {
            spec: spec.to_owned(),
            reason: reason.into(),
        }
    }

    pub(crate) fn table(file: &str, line: Option<usize>, reason: impl Into<String>) -> Self {
        CampaignError::Table {
            file: file.to_owned(),
            line,
            reason: reason.into(),
        }
    }

    /// This error as the reason of a problem with `spec` (a field or value inside it): a
    /// [`CampaignError::Spec`] keeps its own argument.
    pub(crate) fn within(self, spec: &str) -> Self {
        match self {
            CampaignError::Spec { .. } => self,
            other => CampaignError::spec(spec, other.to_string()),
        }
    }
}
