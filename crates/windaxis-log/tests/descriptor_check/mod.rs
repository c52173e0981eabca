//! Shared by the descriptor tests (descriptor, gust_descriptor, feedback_descriptor): compile a .proto with protox and compare it with the
//! checked-in, embedded descriptor (or rewrite that under `WINDAXIS_BLESS_DESCRIPTOR=1`).

use std::path::PathBuf;

use foxglove::prost_types;
use prost::Message as _;

pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// What protox compiles from `proto/windaxis/v1/<name>.proto`: no source info (comments).
pub fn compile_proto(name: &str) -> Vec<u8> {
    let mut compiler = protox::Compiler::new([crate_dir().join("proto")]).expect("include dir");
    compiler
        .include_source_info(false)
        .include_imports(true)
        .open_file(format!("windaxis/v1/{name}.proto"))
        .unwrap_or_else(|e| panic!("{name}.proto does not compile: {e:?}"));
    compiler.encode_file_descriptor_set()
}

/// The embedded descriptor equals what `<name>.proto` compiles to (`test`: the test target
/// that regenerates it).
pub fn check_checked_in_descriptor(name: &str, embedded: &[u8], test: &str) {
    let compiled = compile_proto(name);
    let path = crate_dir().join(format!("proto/windaxis_v1_{name}.binpb"));
    if std::env::var_os("WINDAXIS_BLESS_DESCRIPTOR").is_some() {
        std::fs::write(&path, &compiled).expect("write descriptor");
        eprintln!("wrote {}", path.display());
        return;
    }
    let a = prost_types::FileDescriptorSet::decode(embedded).expect("embedded descriptor");
    let b = prost_types::FileDescriptorSet::decode(compiled.as_slice()).unwrap();
    assert_eq!(
        a, b,
        "proto/windaxis_v1_{name}.binpb is stale: run \
         WINDAXIS_BLESS_DESCRIPTOR=1 cargo test -p windaxis-log --test {test}"
    );
}
