return Application {
  name = "x",
  run = os.execute("echo pwned")
}
