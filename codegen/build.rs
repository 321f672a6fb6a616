fn main() {
    // Only to give the crate an OUT_DIR inside the target directory, from which the
    // default location of vsc's cache is found (see src/bridge/settings.rs).
    println!("cargo::rerun-if-changed=build.rs");
}
