return include "../../../../etc/passwd"
