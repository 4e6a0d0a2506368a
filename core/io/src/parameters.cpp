// PLACEHOLDER (io helper replaces this file)
