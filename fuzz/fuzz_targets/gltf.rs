//! Fuzzes the gltf loader from bytes (see `potroll::fuzzing`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    potroll::io::fuzzing::load("glb", data);
});
