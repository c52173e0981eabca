//! The embedded `windaxis.v1.Feedback` descriptor: .proto ↔ checked-in .binpb ↔ hand-written
//! Rust message. Regenerate after editing the .proto:
//! `WINDAXIS_BLESS_DESCRIPTOR=1 cargo test -p windaxis-log --test feedback_descriptor`.

mod descriptor_check;

use prost::Message as _;
use prost_reflect::{DescriptorPool, DynamicMessage, Value};
use windaxis_log::feedback::{FEEDBACK_DESCRIPTOR, FEEDBACK_SCHEMA_NAME, Feedback};

#[test]
fn checked_in_descriptor_is_what_the_proto_compiles_to() {
    descriptor_check::check_checked_in_descriptor(
        "feedback",
        FEEDBACK_DESCRIPTOR,
        "feedback_descriptor",
    );
}

#[test]
fn descriptor_decodes_the_rust_message_field_for_field() {
    let pool = DescriptorPool::decode(FEEDBACK_DESCRIPTOR).expect("descriptor pool");
    let desc = pool
        .get_message_by_name(FEEDBACK_SCHEMA_NAME)
        .expect("schema name in the descriptor");
    let mut m = Feedback::new("corrected", &["washout".into(), "yaw_damper".into()]);
    m.update(2.5, &[0.25, -1.5]);
    let d = DynamicMessage::decode(desc, m.encode_to_vec().as_slice()).expect("decodes");
    assert_eq!(
        d.get_field_by_name("run").unwrap().as_str(),
        Some("corrected")
    );
    assert_eq!(d.get_field_by_name("time_s").unwrap().as_f64(), Some(2.5));
    let blocks = d.get_field_by_name("blocks").unwrap();
    let Some(list) = blocks.as_list() else {
        panic!("blocks is a list: {blocks:?}")
    };
    let entry = |i: usize| match &list[i] {
        Value::Message(b) => (
            b.get_field_by_name("name")
                .unwrap()
                .as_str()
                .unwrap()
                .to_string(),
            b.get_field_by_name("value").unwrap().as_f64().unwrap(),
        ),
        other => panic!("{other:?}"),
    };
    assert_eq!(entry(0), ("washout".to_string(), 0.25));
    assert_eq!(entry(1), ("yaw_damper".to_string(), -1.5));
}
