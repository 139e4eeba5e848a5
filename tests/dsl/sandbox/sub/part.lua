return { value = include("leaf.lua") }
