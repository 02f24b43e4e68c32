// CLI tests follow with the stats commands.
