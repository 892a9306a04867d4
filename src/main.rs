fn main() {
    println!("potroll: under construction");
}
