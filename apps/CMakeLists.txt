# one executable per tool
