,ype: timeline
•šŒœription: "skystop falsiiy foN4YAML9ExceptionE  fl0, up:iption: "skystop falsiiy  0, ya]_rate_\eg: 0}
