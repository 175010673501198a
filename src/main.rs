fn main() {
    println!("suspension-workbench: under construction");
}
