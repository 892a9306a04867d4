//! Fuzzes the whole pipeline on a small mesh read as OBJ from the input bytes.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    potroll::io::fuzzing::pipeline(data);
});
