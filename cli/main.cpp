// TEMPORARY: the CLI lands with its own change.
int main() { return 0; }
