-- A hostile model: it must end in one diagnostic, quickly.
os.execute("touch /tmp/itasc_sandbox_escaped")
return Application{name = "x"}
