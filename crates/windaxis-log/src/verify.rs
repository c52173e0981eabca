//! Reading an MCAP file back with every check the mcap crate offers (chunk, data-section and
//! summary CRCs, end magic), and summarising what is in it: what tests of logs assert on.

use std::collections::BTreeMap;

use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// One channel's contents.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChannelSummary {
    pub schema_name: String,
    pub schema_encoding: String,
    pub message_encoding: String,
    pub messages: u64,
    pub first_log_time_ns: u64,
    pub last_log_time_ns: u64,
    /// Every message had log_time = publish_time and log times never decreased.
    pub times_consistent: bool,
}

/// What a file holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FileSummary {
    /// By topic.
    pub channels: BTreeMap<String, ChannelSummary>,
    pub attachments: Vec<String>,
    pub metadata: Vec<String>,
}

/// Why bytes are not a complete, valid MCAP file.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// A CRC, a record or the file's structure (the reader's error).
    #[error("MCAP read error: {0}")]
    Read(mcap::McapError),
    #[error("bad record: {0}")]
    Record(mcap::McapError),
    /// The messages or the summary section do not decode.
    #[error("{0}")]
    Decode(mcap::McapError),
    #[error("no records")]
    NoRecords,
    /// An interrupted write (the summary is written last).
    #[error("no summary section")]
    NoSummary,
}

/// Verifies the CRCs and structure of an MCAP file's bytes and summarises it.
pub fn verify(bytes: &[u8]) -> Result<FileSummary, VerifyError> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_validate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_check_finishes_after_end_magic(true),
    );
    let mut pos = 0;
    let mut record_count = 0usize;
    while let Some(event) = reader.next_event() {
        match event.map_err(VerifyError::Read)? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(bytes.len() - pos);
                reader.insert(n).copy_from_slice(&bytes[pos..pos + n]);
                reader.notify_read(n);
                pos += n;
            }
            LinearReadEvent::Record { opcode, data } => {
                mcap::parse_record(opcode, data).map_err(VerifyError::Record)?;
                record_count += 1;
            }
        }
    }
    if record_count == 0 {
        return Err(VerifyError::NoRecords);
    }
    let mut summary = FileSummary::default();
    for m in mcap::MessageStream::new(bytes).map_err(VerifyError::Decode)? {
        let m = m.map_err(VerifyError::Decode)?;
        let c = summary
            .channels
            .entry(m.channel.topic.clone())
            .or_insert_with(|| {
                let schema = m.channel.schema.as_ref();
                ChannelSummary {
                    schema_name: schema.map_or(String::new(), |s| s.name.clone()),
                    schema_encoding: schema.map_or(String::new(), |s| s.encoding.clone()),
                    message_encoding: m.channel.message_encoding.clone(),
                    first_log_time_ns: m.log_time,
                    times_consistent: true,
                    ..Default::default()
                }
            });
        if m.log_time != m.publish_time || m.log_time < c.last_log_time_ns {
            c.times_consistent = false;
        }
        c.messages += 1;
        c.last_log_time_ns = m.log_time;
    }
    let parsed = mcap::Summary::read(bytes)
        .map_err(VerifyError::Decode)?
        .ok_or(VerifyError::NoSummary)?;
    for a in &parsed.attachment_indexes {
        summary.attachments.push(a.name.clone());
    }
    for m in &parsed.metadata_indexes {
        summary.metadata.push(m.name.clone());
    }
    Ok(summary)
}
