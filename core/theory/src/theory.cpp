// PLACEHOLDER (theory helper replaces this file)
