//! Points `include!` at the converted cases: `$GLISTEN_FUZZ_CASES` (set by
//! `glisten-fuzz convert`), else the committed sample in
//! `fuzz/corpus/convert/`.

fn main() {
    println!("cargo:rerun-if-env-changed=GLISTEN_FUZZ_CASES");
    let dir = std::env::var("GLISTEN_FUZZ_CASES").unwrap_or_else(|_| {
        let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it");
        format!("{manifest}/../corpus/convert")
    });
    for k in 0..4 {
        println!("cargo:rerun-if-changed={dir}/case{k}.rs");
    }
    println!("cargo:rustc-env=GLISTEN_FUZZ_CASES_DIR={dir}");
}
