// No such module next to the script.
import "nothere" as m;
