//! The embedded `windaxis.v1.Gust` descriptor: .proto ↔ checked-in .binpb ↔ hand-written Rust
//! message. Regenerate after editing the .proto:
//! `WINDAXIS_BLESS_DESCRIPTOR=1 cargo test -p windaxis-log --test gust_descriptor`.

mod descriptor_check;

use prost::Message as _;
use prost_reflect::{DescriptorPool, DynamicMessage, Value};
use windaxis_log::gust::{GUST_DESCRIPTOR, GUST_SCHEMA_NAME, Gust, GustSample};

#[test]
fn checked_in_descriptor_is_what_the_proto_compiles_to() {
    descriptor_check::check_checked_in_descriptor("gust", GUST_DESCRIPTOR, "gust_descriptor");
}

#[test]
fn descriptor_decodes_the_rust_message_field_for_field() {
    let pool = DescriptorPool::decode(GUST_DESCRIPTOR).expect("descriptor pool");
    let desc = pool
        .get_message_by_name(GUST_SCHEMA_NAME)
        .expect("schema name in the descriptor");
    let mut m = Gust::new("corrected");
    m.update_from(&GustSample {
        time_s: 1.5,
        velocity_ned_mps: [1.0, 2.0, 3.0],
        rate_ned_mps2: [4.0, 5.0, 6.0],
        rotation_body_rps: [7.0, 8.0, 9.0],
        wind_ned_mps: [10.0, 11.0, 12.0],
    });
    let d = DynamicMessage::decode(desc, m.encode_to_vec().as_slice()).expect("decodes");
    assert_eq!(
        d.get_field_by_name("run").unwrap().as_str(),
        Some("corrected")
    );
    assert_eq!(d.get_field_by_name("time_s").unwrap().as_f64(), Some(1.5));
    let field = |msg: &str, sub: &str| -> f64 {
        match d.get_field_by_name(msg).unwrap().as_ref() {
            Value::Message(inner) => inner.get_field_by_name(sub).unwrap().as_f64().unwrap(),
            other => panic!("{msg}: {other:?}"),
        }
    };
    assert_eq!(field("velocity_ned_mps", "down"), 3.0);
    assert_eq!(field("rate_ned_mps2", "north"), 4.0);
    assert_eq!(field("rotation_body_rps", "y"), 8.0);
    assert_eq!(field("wind_ned_mps", "east"), 11.0);
}
