//! The `ethical-layer` binary: everything is in the library; see [`ethical_layer::cli`].

fn main() {
    std::process::exit(ethical_layer::cli::main());
}
