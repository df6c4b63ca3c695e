// Imports stay inside the script's folder.
import "../secrets" as s;
