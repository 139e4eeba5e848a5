return {
  name = "a"
  uri = "b"
}
