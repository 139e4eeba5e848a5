part_value = Task{
  name = "included"}
