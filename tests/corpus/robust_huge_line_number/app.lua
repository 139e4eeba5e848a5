-- An error message whose line number does not fit an int: std::stoi threw (exit 134).
error("app.lua:99999999999999999999999: no such line", 0)
